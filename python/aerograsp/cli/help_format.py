"""The help formatter of the subcommands whose description has several paragraphs.

argparse's default formatter joins paragraphs into one; RawDescriptionHelpFormatter keeps
the source's own line breaks, so the text no longer follows the terminal's width. This one
re-wraps each paragraph (separated by a blank line) to the width every other help text uses.
"""
from __future__ import annotations

import argparse
import textwrap


class ParagraphHelpFormatter(argparse.HelpFormatter):
    """Wraps the description and the epilog paragraph by paragraph."""

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        paragraphs = [" ".join(p.split()) for p in text.split("\n\n")]
        return "\n\n".join(textwrap.fill(p, width, initial_indent=indent, subsequent_indent=indent)
                           for p in paragraphs if p)


__all__ = ["ParagraphHelpFormatter"]
