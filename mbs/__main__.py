"""``python -m mbs`` is the ``mbs`` command; :func:`main` is also its console entry point."""

import sys

#: The exit code of a command interrupted by Ctrl-C (128 + SIGINT, as a shell reports it).
EXIT_INTERRUPTED = 130


def main() -> int:
    """Run the ``mbs`` command: a Ctrl-C while the command line and the engine load prints
    one line and returns 130, as one during the command does (see :func:`mbs.app.cli.main`)."""
    try:
        from .app.cli import main as cli_main
    except KeyboardInterrupt:
        print("mbs: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    return cli_main()


if __name__ == "__main__":
    sys.exit(main())
