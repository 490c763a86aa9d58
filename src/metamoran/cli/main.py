"""The ``metamoran`` command: a thin click layer over the library.

Every subcommand lives in its own module of this package and is added below. Bad input
raises :class:`metamoran.errors.InputError`; :func:`main` prints it as one line on
stderr (``metamoran: error: FILE: what (expected X, found Y)``) and exits with status 2,
never with a traceback.
"""

from __future__ import annotations

import sys

import click

from .. import __version__
from ..errors import InputError


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="metamoran")
def cli() -> None:
    """Metamoran: camera-guided mmWave radar depth imaging.

    Simulate a scene, process MMWCAS radar captures, calibrate a rig, fuse camera and
    radar into per-object depth images, and evaluate against the paper.
    """


def _register() -> None:
    # One line per subcommand module; each exposes ``command`` (a click command/group).
    from . import calibrate

    cli.add_command(calibrate.command)
    cli.add_command(__import__(f"{__package__}.segment", fromlist=["command"]).command)
    cli.add_command(__import__(f"{__package__}.depth", fromlist=["command"]).command)
    cli.add_command(__import__(f"{__package__}.radar", fromlist=["command"]).command)
    cli.add_command(__import__(f"{__package__}.eval", fromlist=["command"]).command)
    cli.add_command(__import__(f"{__package__}.simulate", fromlist=["command"]).command)
    cli.add_command(__import__(f"{__package__}.run", fromlist=["command"]).command)


_register()


def main(argv: list[str] | None = None) -> int:
    """Entry point: run the CLI, turning bad input into a one-line error."""
    try:
        cli.main(args=argv, prog_name="metamoran", standalone_mode=False)
    except InputError as exc:
        click.echo(f"metamoran: error: {exc}", err=True)
        return 2
    except click.exceptions.Abort:
        click.echo("metamoran: aborted", err=True)
        return 130
    except click.ClickException as exc:
        exc.show()
        return exc.exit_code
    except click.exceptions.Exit as exc:
        return exc.exit_code
    except (FileNotFoundError, IsADirectoryError, PermissionError) as exc:
        click.echo(f"metamoran: error: {exc.filename}: {exc.strerror}", err=True)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
