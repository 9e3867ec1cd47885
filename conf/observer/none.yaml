# No observer: the controller measures the state it feeds back (chapters 1-4).
name: none
