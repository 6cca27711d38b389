"""Sub-commands of ``python -m verify``.

Each module defines ``add_arguments(parser)`` (cheap: no heavy imports at module level)
and ``run(args) -> int`` (the exit code).
"""
