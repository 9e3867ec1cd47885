# No observer: the controller measures the state it feeds back (chapters 1-4).
module: ailc_cli.components.observers.none   # the module of its form and gains
