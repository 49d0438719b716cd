"""subsume: behavior-based robot architectures that learn.

- ``ObelixEnv`` is the OBELIX box-pushing world as a Gymnasium environment, registered as
  ``subsume/Obelix-v0`` (``gymnasium.make("subsume/Obelix-v0", world="sparse")``), and
  ``ObelixVectorEnv`` steps many robots in one call.
- ``compile`` checks an architecture and gives its plan or its diagnostics; ``run``, ``ab`` and
  ``study`` run it as the ``subsume`` command line does, with results that load into pandas.

Every error subsume reports raises ``SubsumeError`` with the text its command line prints.
"""

from ._subsume import SubsumeError
from .compiler import Compilation, Diagnostic, compile, format
from .env import ObelixEnv, ObelixVectorEnv, register_environments
from .results import Comparison, RunResult, StudyResult, ab, run, study

__all__ = [
    "Comparison",
    "Compilation",
    "Diagnostic",
    "ObelixEnv",
    "ObelixVectorEnv",
    "RunResult",
    "StudyResult",
    "SubsumeError",
    "ab",
    "compile",
    "format",
    "register_environments",
    "run",
    "study",
]

register_environments()
