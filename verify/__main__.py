"""``python -m verify``: the signal handlers first (:func:`verify.interrupt.own_process`),
then the command line (:func:`verify.cli.run`)."""

from verify import interrupt

interrupt.own_process()

from verify.cli import run  # noqa: E402 - after the handlers, so Ctrl-C is never a traceback

if __name__ == "__main__":
    run()
