"""Dynamic-texture extension: patches, per-patch models, seams and the pipeline that joins them."""
