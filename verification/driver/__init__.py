"""One run and its interfaces: `run_scene`, its result files, the CLI and the Python API."""
