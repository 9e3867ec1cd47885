"""Running jobs: one experiment's iterations (:mod:`.experiment`), a job in its run folder
(:mod:`.app`), the folder's ownership and marks (:mod:`.folder`) and resuming a sweep
(:mod:`.resume`).
"""
