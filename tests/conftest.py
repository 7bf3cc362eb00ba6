"""Test configuration shared by the suite.

Under CI (``CI`` set, as `.ci/run` is run) hypothesis draws the same examples on every run
(``derandomize``), so that a landing is judged on the code, not on the luck of the draw;
locally the examples stay random, which is how new counter-examples are found.  A failure
found locally is added as an explicit ``@example`` or a regression test.
"""

from __future__ import annotations

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, database=None)
if os.environ.get("CI"):
    settings.load_profile("ci")
