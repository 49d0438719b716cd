"""The compiler from Python: a plan (a dict and its stable text) or diagnostics."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Tuple, Union

from . import _subsume


@dataclass(frozen=True)
class Diagnostic:
    """One problem of an architecture file, as ``subsume check --message-format json`` gives it."""

    code: str
    severity: str
    message: str
    span: Tuple[int, int]
    """Byte offsets of the text the problem is about."""
    line: int
    column: int
    label: str
    hints: List[str] = field(default_factory=list)
    file: str = ""

    @property
    def is_error(self) -> bool:
        return self.severity == "error"


@dataclass(frozen=True)
class Compilation:
    """What compiling one architecture gave: the plan when it compiled, and every diagnostic."""

    ok: bool
    plan: Optional[Dict[str, Any]]
    plan_text: str
    """The plan's stable text, the form to snapshot (``subsume compile --emit plan``)."""
    diagnostics: List[Diagnostic]
    rendered: str
    """The diagnostics as ``subsume check`` prints them."""

    @property
    def errors(self) -> List[Diagnostic]:
        return [diagnostic for diagnostic in self.diagnostics if diagnostic.is_error]

    @property
    def warnings(self) -> List[Diagnostic]:
        return [diagnostic for diagnostic in self.diagnostics if not diagnostic.is_error]


def _source(path_or_text: Union[str, "os.PathLike[str]"]) -> str:
    return os.fspath(path_or_text)


def compile(path_or_text: Union[str, "os.PathLike[str]"]) -> Compilation:
    """Compiles an architecture: its text, a path to an ``.arch`` file, or a shipped one's name
    (``"obelix3"``). Never raises for a problem of the architecture itself: those are
    ``diagnostics``; an unreadable file raises ``SubsumeError``."""
    ok, plan_json, plan_text, diagnostics_json, rendered = _subsume.compile(_source(path_or_text))
    diagnostics = [
        Diagnostic(
            code=item["code"],
            severity=item["severity"],
            message=item["message"],
            span=(item["span"]["start"], item["span"]["end"]),
            line=item["start"]["line"],
            column=item["start"]["column"],
            label=item["label"],
            hints=list(item["hints"]),
            file=item["file"],
        )
        for item in json.loads(diagnostics_json)
    ]
    return Compilation(
        ok=ok,
        plan=json.loads(plan_json) if ok else None,
        plan_text=plan_text,
        diagnostics=diagnostics,
        rendered=rendered,
    )


def format(text: str) -> str:
    """Architecture text in the canonical layout of ``subsume fmt``."""
    return _subsume.format(text)
