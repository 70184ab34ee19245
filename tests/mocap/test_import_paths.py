"""The mocap modules after the split: every old import path still gives the same objects."""

import importlib

import pytest

MOVED = [
    # old module, name, new module
    ("chaosynth.mocap.asf", "Skeleton", "chaosynth.mocap.skeleton"),
    ("chaosynth.mocap.asf", "Bone", "chaosynth.mocap.skeleton"),
    ("chaosynth.mocap.asf", "ROOT_CHANNELS", "chaosynth.mocap.skeleton"),
    ("chaosynth.mocap.asf", "CMU_AMC_ORDER", "chaosynth.mocap.skeleton"),
    ("chaosynth.mocap.asf", "read_asf", "chaosynth.mocap.formats.asf"),
    ("chaosynth.mocap.asf", "parse_asf", "chaosynth.mocap.formats.asf"),
    ("chaosynth.mocap.amc", "Motion", "chaosynth.mocap.formats.amc"),
    ("chaosynth.mocap.amc", "write_amc", "chaosynth.mocap.formats.amc"),
    ("chaosynth.mocap.amc", "format_number", "chaosynth.mocap.formats.amc"),
    ("chaosynth.mocap.bvh", "read_bvh", "chaosynth.mocap.formats.bvh"),
    ("chaosynth.mocap.bvh", "write_bvh_like", "chaosynth.mocap.formats.bvh"),
    ("chaosynth.mocap.bvh", "bvh_forward_kinematics", "chaosynth.mocap.bvh_kinematics"),
    ("chaosynth.mocap.bvh", "bvh_motion", "chaosynth.mocap.bvh_kinematics"),
    ("chaosynth.mocap.bvh", "UNITS", "chaosynth.mocap.bvh_kinematics"),
    ("chaosynth.mocap.bvh", "BVH", "chaosynth.mocap.formats.bvh"),
    ("chaosynth.mocap._text", "to_float", "chaosynth.mocap.formats._text"),
    ("chaosynth.mocap.skeleton", "forward_kinematics", "chaosynth.mocap.kinematics"),
    ("chaosynth.mocap.skeleton", "joint_names", "chaosynth.mocap.kinematics"),
    ("chaosynth.mocap.skeleton", "bone_lengths", "chaosynth.mocap.kinematics"),
    ("chaosynth.mocap.pipeline", "fit_series", "chaosynth.mocap.model"),
    ("chaosynth.mocap.pipeline", "fit_motion_model", "chaosynth.mocap.model"),
    ("chaosynth.mocap.pipeline", "forecast_series", "chaosynth.mocap.model"),
    ("chaosynth.mocap.pipeline", "decode_continuation", "chaosynth.mocap.model"),
    ("chaosynth.mocap.pipeline", "level_series", "chaosynth.mocap.model"),
    ("chaosynth.mocap.pipeline", "loop_window", "chaosynth.predict.no_stall"),
    ("chaosynth.mocap.pipeline", "observed_limits", "chaosynth.mocap.limits"),
    ("chaosynth.mocap.pipeline", "clamp_to", "chaosynth.mocap.limits"),
    ("chaosynth.mocap.pipeline", "keep_contacts", "chaosynth.mocap.contacts"),
    ("chaosynth.mocap.pipeline", "synthesize_positions", "chaosynth.mocap.positions"),
    ("chaosynth.mocap.pipeline", "encode_positions", "chaosynth.mocap.positions"),
]


@pytest.mark.parametrize("old, name, new", MOVED, ids=lambda v: v if isinstance(v, str) else None)
def test_old_import_paths_give_the_moved_objects(old, name, new):
    assert getattr(importlib.import_module(old), name) is getattr(importlib.import_module(new), name)


def test_pipeline_all_is_importable():
    pipeline = importlib.import_module("chaosynth.mocap.pipeline")
    for name in pipeline.__all__:
        assert hasattr(pipeline, name), name


def test_skeleton_has_no_other_attributes():
    skeleton = importlib.import_module("chaosynth.mocap.skeleton")
    with pytest.raises(AttributeError, match="no_such_name"):
        skeleton.no_such_name  # noqa: B018


def test_the_formats_are_the_mocap_modules_that_write_files():
    """File I/O (chaosynth.io) is imported by the format modules only (and not by the data model)."""
    import ast
    from pathlib import Path

    root = Path(importlib.import_module("chaosynth.mocap").__file__).parent
    for path in sorted(root.rglob("*.py")):
        mods = {n.module for n in ast.walk(ast.parse(path.read_text())) if isinstance(n, ast.ImportFrom) and n.module}
        if any(m.startswith("chaosynth.io") for m in mods):
            assert path.parent.name == "formats", path
