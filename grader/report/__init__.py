"""Exporters: CSV, JSON, HTML and Gradescope's JSON. They read results, nothing else."""
