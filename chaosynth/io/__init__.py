"""Reading and writing series, motion and video files (outputs written to a temp file and renamed)."""
