"""Studies that chain several curves and maps into one written report (e.g. `modes`)."""
