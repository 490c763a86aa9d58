"""The ``metamoran`` command: a thin click layer over the library.

Every subcommand lives in its own module of this package and is added below. Bad input
raises :class:`metamoran.errors.InputError`; :func:`main` prints it as one line on
stderr (``metamoran: error: FILE: what (expected X, found Y)``) and exits with status 2,
never with a traceback.
"""

from __future__ import annotations

import signal
import sys
import threading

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
    cli.add_command(__import__(f"{__package__}.bundle", fromlist=["command"]).command)


_register()


def main(argv: list[str] | None = None) -> int:
    """Entry point: run the CLI, turning bad input into a one-line error.

    SIGTERM is turned into an exit like Ctrl-C's, so that temporary outputs are removed
    on the way out (:mod:`metamoran.io.atomic`): one line, ``metamoran: terminated``,
    and exit status 143 (128 + 15, the shell's convention); the previous handler is
    restored after.
    """
    previous = _exit_on_sigterm()
    try:
        # without standalone mode click returns a command's click.exceptions.Exit code
        status = cli.main(args=argv, prog_name="metamoran", standalone_mode=False)
        if isinstance(status, int) and not isinstance(status, bool):
            return status
    except InputError as exc:
        click.echo(f"metamoran: error: {exc}", err=True)
        return 2
    except click.exceptions.Abort:
        click.echo("metamoran: aborted", err=True)
        return 130
    except _Terminated as exc:
        click.echo("metamoran: terminated", err=True)
        return exc.code
    except click.UsageError as exc:  # one line, not click's usage block
        command = exc.ctx.command_path if exc.ctx is not None else "metamoran"
        click.echo(f"metamoran: error: {exc.format_message()} (see {command} --help)",
                   err=True)
        return exc.exit_code
    except click.ClickException as exc:
        exc.show()
        return exc.exit_code
    except click.exceptions.Exit as exc:
        return exc.exit_code
    except OSError as exc:  # the file system refused: a missing, unwritable, full path
        where = exc.filename if exc.filename is not None else "metamoran"
        click.echo(f"metamoran: error: {where}: {exc.strerror or exc}", err=True)
        return 2
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    return 0


class _Terminated(SystemExit):
    """SIGTERM as an exit: a ``SystemExit``, so that no ``except Exception`` of a
    batch's per-capture error handling takes it for one capture's error."""


def _terminated(signum: int, frame) -> None:
    raise _Terminated(128 + signum)


def _exit_on_sigterm():
    """Install :func:`_terminated` for SIGTERM (main thread only); the old handler."""
    if threading.current_thread() is not threading.main_thread():
        return None
    return signal.signal(signal.SIGTERM, _terminated)


if __name__ == "__main__":
    sys.exit(main())
