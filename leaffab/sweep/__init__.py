"""Sweeps over design keys (docs/model.md §11): a SPEC.toml names a base design and the values or
ranges of any design keys; every row is one design, evaluated by one function
(:func:`leaffab.sweep.evaluate.evaluate_design`: the cut check, the landscape, the capture window,
the leaf's mass and size) on a local process pool or a Dask cluster, checkpointed so that a rerun
computes only the missing rows, and written as one Parquet (or CSV) table."""
