"""What a run writes and how it is read back: traces (HDF5), tables, figures, the files'
manifest, the iteration metrics and the pandas analysis (``load_run``, ``load_sweep``).
"""
