import os

import pytest

from chaosynth.errors import InputError
from chaosynth.io.atomic import MARKER, atomic_path, check_output, command_scope


def test_output_gets_normal_permissions(tmp_path):
    out = tmp_path / "a.txt"
    with atomic_path(out) as tmp:
        tmp.write_text("x")
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask


def test_failure_leaves_existing_output_untouched(tmp_path):
    out = tmp_path / "a.txt"
    out.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_path(out) as tmp:
            tmp.write_text("new")
            raise RuntimeError("boom")
    assert out.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_check_output_rules(tmp_path):
    inp = tmp_path / "in.csv"
    inp.write_text("1")
    with pytest.raises(InputError, match="input"):
        check_output(inp, force=True, inputs=[inp])
    with pytest.raises(InputError, match="--force"):
        check_output(inp, force=False)
    with pytest.raises(InputError, match="does not exist"):
        check_output(tmp_path / "no" / "x.csv")


# --------------------------------------------------------------------------- never destroy a user's files


def _user_folder(folder):
    """A folder of the user's own files; returns {relative path: bytes} to compare with later."""
    folder.mkdir()
    (folder / "notes.txt").write_bytes(b"my notes\n")
    (folder / "sub").mkdir()
    (folder / "sub" / "photo.png").write_bytes(bytes(range(256)) * 4)
    return _snapshot(folder)


def _snapshot(folder):
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _chaosynth_folder(path, n=2):
    with atomic_path(path, directory=True) as tmp:
        for i in range(n):
            (tmp / f"frame_{i:05d}.png").write_bytes(b"png%d" % i)


@pytest.mark.parametrize("force", [False, True])
def test_folder_of_user_files_is_never_replaced(tmp_path, force):
    mydata = tmp_path / "mydata"
    before = _user_folder(mydata)
    with pytest.raises(InputError, match="did not write"):
        check_output(mydata, force=force, directory=True)
    # the writer itself refuses too (a library call that skipped check_output)
    with pytest.raises(InputError, match="did not write"):
        with atomic_path(mydata, directory=True) as tmp:
            (tmp / "frame_00000.png").write_bytes(b"x")
    assert _snapshot(mydata) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mydata"]  # no temporary left


def test_chaosynth_folder_is_marked_and_replaced(tmp_path):
    out = tmp_path / "frames"
    _chaosynth_folder(out, n=3)
    assert (out / MARKER).is_file()
    assert check_output(out, force=True, directory=True) == out
    with pytest.raises(InputError, match="--force"):
        check_output(out, force=False, directory=True)
    _chaosynth_folder(out, n=1)
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "frame_00000.png"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frames"]


def test_chaosynth_folder_with_a_user_file_added_is_refused(tmp_path):
    out = tmp_path / "frames"
    _chaosynth_folder(out)
    (out / "my_edit.txt").write_bytes(b"keep me")
    before = _snapshot(out)
    with pytest.raises(InputError, match="my_edit.txt"):
        check_output(out, force=True, directory=True)
    with pytest.raises(InputError, match="my_edit.txt"):
        _chaosynth_folder(out)
    assert _snapshot(out) == before


def test_forged_or_foreign_marker_is_refused(tmp_path):
    out = tmp_path / "frames"
    before = _user_folder(out)
    (out / MARKER).write_bytes(b"not ours\n")
    before[MARKER] = b"not ours\n"
    with pytest.raises(InputError, match="did not write"):
        check_output(out, force=True, directory=True)
    assert _snapshot(out) == before


def test_empty_folder_may_be_filled_with_force(tmp_path):
    out = tmp_path / "empty"
    out.mkdir()
    with pytest.raises(InputError, match="--force"):
        check_output(out, force=False, directory=True)
    check_output(out, force=True, directory=True)
    _chaosynth_folder(out)
    assert (out / "frame_00001.png").read_bytes() == b"png1"


def test_symlink_to_a_folder_is_refused(tmp_path):
    mydata = tmp_path / "mydata"
    before = _user_folder(mydata)
    link = tmp_path / "link"
    link.symlink_to(mydata, target_is_directory=True)
    with pytest.raises(InputError, match="symbolic link"):
        check_output(link, force=True, directory=True)
    with pytest.raises(InputError, match="symbolic link"):
        _chaosynth_folder(link)
    assert _snapshot(mydata) == before and link.is_symlink()


def test_output_holding_an_input_is_refused(tmp_path):
    folder = tmp_path / "clips"
    before = _user_folder(folder)
    inp = folder / "notes.txt"
    for out in (folder, tmp_path):
        with pytest.raises(InputError, match="holds the input"):
            check_output(out, force=True, inputs=[inp], directory=True)
    # through a symbolic link to the input's folder
    link = tmp_path / "alias"
    link.symlink_to(folder, target_is_directory=True)
    with pytest.raises(InputError, match="holds the input|symbolic link"):
        check_output(link, force=True, inputs=[inp], directory=True)
    # the input folder itself (a PNG folder input), or an output inside it
    with pytest.raises(InputError, match="is the input"):
        check_output(folder, force=True, inputs=[folder], directory=True)
    with pytest.raises(InputError, match="inside the input folder"):
        check_output(folder / "new.avi", force=True, inputs=[folder])
    assert _snapshot(folder) == before


def test_current_folder_is_refused(tmp_path, monkeypatch):
    folder = tmp_path / "clips"
    before = _user_folder(folder)
    monkeypatch.chdir(folder)
    for out in (".", "./", "..", "sub/..", str(folder)):
        for directory in (False, True):
            with pytest.raises(InputError, match="current folder"):
                check_output(out, force=True, inputs=[folder / "notes.txt"], directory=directory)
    with pytest.raises(InputError, match="current folder"):
        with atomic_path(".", directory=True):
            pass
    assert _snapshot(folder) == before


def test_single_file_output_replaces_only_a_regular_file(tmp_path):
    mydata = tmp_path / "mydata.avi"
    before = _user_folder(mydata)
    with pytest.raises(InputError, match="is a folder"):
        check_output(mydata, force=True)
    with pytest.raises(InputError, match="is a folder"):
        with atomic_path(mydata) as tmp:
            tmp.write_bytes(b"video")
    assert _snapshot(mydata) == before
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    with pytest.raises(InputError, match="not a regular file"):
        check_output(fifo, force=True)
    # a file where a folder output is asked for is not replaced either
    f = tmp_path / "frames"
    f.write_bytes(b"mine")
    with pytest.raises(InputError, match="not a folder"):
        check_output(f, force=True, directory=True)
    assert f.read_bytes() == b"mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frames", "mydata.avi", "pipe.csv"]


def test_hardlink_of_the_input_is_refused(tmp_path):
    inp = tmp_path / "in.csv"
    inp.write_bytes(b"1\n2\n")
    os.link(inp, tmp_path / "alias.csv")
    with pytest.raises(InputError, match="is the input"):
        check_output(tmp_path / "alias.csv", force=True, inputs=[inp])


@pytest.mark.parametrize("native", [True, False])
@pytest.mark.parametrize("directory", [False, True])
def test_output_appearing_meanwhile_is_not_replaced(tmp_path, monkeypatch, native, directory):
    from chaosynth.io import atomic

    if not native:
        monkeypatch.setattr(atomic, "_renameat2_fn", False)  # the link + unlink fallback
    out = tmp_path / ("frames" if directory else "out.csv")
    with command_scope():
        check_output(out, force=False, directory=directory)
        # another run writes the same path while this one works
        if directory:
            before = _user_folder(out)
        else:
            out.write_bytes(b"the other run's output")
        with pytest.raises(InputError, match="appeared while"):
            with atomic_path(out, directory=directory) as tmp:
                if directory:
                    (tmp / "frame_00000.png").write_bytes(b"x")
                else:
                    tmp.write_bytes(b"mine")
    if directory:
        assert _snapshot(out) == before
    else:
        assert out.read_bytes() == b"the other run's output"
    assert [p.name for p in tmp_path.iterdir()] == [out.name]
    # with --force the later run replaces a file (not a user's folder)
    if not directory:
        with command_scope():
            check_output(out, force=True)
            with atomic_path(out) as tmp:
                tmp.write_bytes(b"mine")
        assert out.read_bytes() == b"mine"


def test_new_output_without_force_is_written(tmp_path):
    out = tmp_path / "new.csv"
    with command_scope():
        check_output(out, force=False)
        with atomic_path(out) as tmp:
            tmp.write_bytes(b"ok")
    assert out.read_bytes() == b"ok" and [p.name for p in tmp_path.iterdir()] == ["new.csv"]
