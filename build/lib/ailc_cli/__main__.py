"""``ailc`` (and ``python -m ailc_cli``): SIGINT and SIGTERM are caught from the first line, so
that an interrupt while the command's modules load exits 130 / 143 with one line as well."""

import sys

from ailc_cli.interrupt import catch_signals, exit_code, signal_name


def main() -> None:
    catch_signals()
    try:
        from ailc_cli.cli import main as command
    except KeyboardInterrupt as exc:
        print(f"ailc: interrupted ({signal_name(exc)})", file=sys.stderr)
        sys.exit(exit_code(exc))
    command()


if __name__ == "__main__":
    main()
