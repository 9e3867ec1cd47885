"""The ``ailc`` command: its subcommands (:mod:`.commands`) and ``--help`` (:mod:`.help`)."""
