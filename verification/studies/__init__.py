"""The study matrix: refinement studies, their gates, the run cache and the `all` runner."""
