"""``ailc`` (and ``python -m ailc_cli``): SIGINT and SIGTERM are caught from the first line, so
that an interrupt while the command's modules load exits 130 / 143 with one line as well."""

import gc
import sys

from ailc_cli.interrupt import catch_signals, exit_code, signal_name


def main() -> None:
    # start-up builds a few hundred thousand objects that live to the end (the modules of numpy,
    # numba and Hydra, a composed config): the cyclic collector's passes over them while they
    # are built find nothing (0.08 s of a warm `ailc run chapter2`). `ailc_cli.cli.commands`
    # turns it on
    # again once a command's start-up is over.
    gc.disable()
    catch_signals()
    try:
        from ailc_cli.cli.commands import main as command
    except KeyboardInterrupt as exc:
        print(f"ailc: interrupted ({signal_name(exc)})", file=sys.stderr)
        sys.exit(exit_code(exc))
    command()


if __name__ == "__main__":
    main()
