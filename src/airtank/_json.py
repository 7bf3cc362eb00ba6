"""JSON of results, shared by every interface (CLI ``--json``, the web API, the report).

Foundation layer: the standard library only (NumPy values are recognised by their
``tolist`` method, so NumPy is never imported here).

>>> import numpy as np
>>> to_jsonable({"p_Pa": np.float64(1e5), "t": (0, 1), "a": np.arange(2)})
{'p_Pa': 100000.0, 't': [0, 1], 'a': [0, 1]}
>>> dumps_one({"V_m3": 0.5, "ok": True})
'{"V_m3":0.5,"ok":true}'
>>> to_jsonable({"x": float("nan")})
Traceback (most recent call last):
...
airtank.errors.AirtankError: internal error: non-finite number nan in a result
"""

from __future__ import annotations

import json
import math
from typing import Any

from airtank.errors import AirtankError

__all__ = ["dumps_one", "to_jsonable"]


def to_jsonable(obj: Any) -> Any:
    """Convert numpy scalars/arrays, tuples and dataclass-likes to JSON types; refuse NaN."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [to_jsonable(v) for v in obj]
    if hasattr(obj, "tolist") and not isinstance(obj, str | bytes):
        return to_jsonable(obj.tolist())
    if hasattr(obj, "to_dict"):
        return to_jsonable(obj.to_dict())
    if isinstance(obj, float):
        if not math.isfinite(obj):
            raise AirtankError(f"internal error: non-finite number {obj!r} in a result")
        return obj
    return obj


def dumps_one(obj: Any) -> str:
    """One result as one compact line of JSON (what ``--json`` prints)."""
    return json.dumps(to_jsonable(obj), indent=None, separators=(",", ":"))
