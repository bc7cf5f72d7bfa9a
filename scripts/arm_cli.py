"""One command-line style for the Python scripts of scripts/, as core/cli.h gives the C
programs and lib_cli.sh the shell scripts: --help prints the usage on stdout, exit 0; a
usage error is one line on stderr, "PROG: MESSAGE (try --help)", exit 2 (argparse's own
error() prints the whole usage text first).

    import arm_cli
    ap = arm_cli.ArgumentParser(description=...)   # an argparse.ArgumentParser otherwise
"""
import argparse


class ArgumentParser(argparse.ArgumentParser):
    """argparse.ArgumentParser whose usage errors are one line (sub-parsers inherit it)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: {message} (try --help)\n")
