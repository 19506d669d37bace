"""Run the `sk8o` command line in this process, as a user would from a shell: exit status, stdout, stderr."""

from __future__ import annotations

from sk8o.cli import main


def run_sk8o(argv: list[str], capsys) -> tuple[int, str, str]:
    """`sk8o ARGV...` in-process; argparse's SystemExit becomes the exit status it carries."""
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 1
    out = capsys.readouterr()
    return code, out.out, out.err
