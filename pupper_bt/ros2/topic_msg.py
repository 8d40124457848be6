"""Messages for ``python -m pupper_bt.topic``: type names, YAML in, YAML out, as ``ros2 topic`` does.

``geometry_msgs/msg/Twist`` (or ``geometry_msgs/Twist``) names the class ``geometry_msgs.msg.Twist``.
A message string is YAML (``"{linear: {x: 0.2}, angular: {z: 0.8}}"``); each key must be one of
the class's fields (``get_fields_and_field_types()``), and each value is converted to that field's
type: nested messages from mappings, numbers for float/double/int fields (an integer field refuses
2.5), text for strings, true/false for booleans, lists for sequences and arrays. Fields not given
keep their defaults. Anything else is an :class:`~pupper_bt.errors.InputError` of one line that
names the field and what it expects. rclpy and the message packages are imported only when used.
"""

from __future__ import annotations

import importlib
import math
import re
from typing import Any

from ..errors import InputError

__all__ = ["message_class", "type_name", "fill_message", "parse_values", "message_to_yaml",
           "message_to_data"]

_TYPE = re.compile(r"^([A-Za-z][A-Za-z0-9_]*)/(?:(msg)/)?([A-Z][A-Za-z0-9_]*)$")
_FLOATS = {"float", "double", "float32", "float64", "long double"}
_INTS = {  # name: (lowest, highest)
    **{f"int{b}": (-(2 ** (b - 1)), 2 ** (b - 1) - 1) for b in (8, 16, 32, 64)},
    **{f"uint{b}": (0, 2 ** b - 1) for b in (8, 16, 32, 64)},
    "char": (0, 255), "octet": (0, 255), "byte": (0, 255),
}
_STRINGS = {"string", "wstring"}
_SEQUENCE = re.compile(r"^sequence<(.+?)(?:, ?\d+)?>$")
_ARRAY = re.compile(r"^(.+)\[(\d+)\]$")
_BOUNDED_STRING = re.compile(r"^w?string<\d+>$")


def message_class(name: str) -> Any:
    """The message class for ``pkg/msg/Name``; InputError if it is malformed or not installed."""
    match = _TYPE.match(name.strip())
    if not match:
        raise InputError(f"bad message type {name!r}: write it as package/msg/Name, "
                         f"e.g. geometry_msgs/msg/Twist")
    package, _, cls = match.groups()
    try:
        module = importlib.import_module(f"{package}.msg")
    except ImportError as exc:
        raise InputError(f"unknown message type {name!r}: no message package {package!r} is "
                         f"installed (pip install 'pupper_bt[ros2]')") from exc
    found = getattr(module, cls, None)
    if found is None or not hasattr(found, "get_fields_and_field_types"):
        raise InputError(f"unknown message type {name!r}: {package}/msg has no {cls}")
    return found


def type_name(cls: Any) -> str:
    """``geometry_msgs/msg/Twist`` for the class ``geometry_msgs.msg.Twist``."""
    package = cls.__module__.split(".")[0]
    return f"{package}/msg/{cls.__name__}"


def parse_values(text: str | None) -> dict:
    """The YAML mapping of a ``ros2 topic pub`` message string (empty: all defaults)."""
    import yaml  # PyYAML comes with rclpy

    if text is None or not text.strip():
        return {}
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        where = getattr(exc, "problem_mark", None)
        at = f" at column {where.column + 1}" if where is not None else ""
        raise InputError(f"the message {text[:60]!r} is not valid YAML{at}: write it like "
                         f"\"{{linear: {{x: 0.2}}}}\"") from exc
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise InputError(f"the message {text[:60]!r} must be a YAML mapping of fields, "
                         f"like \"{{data: 'SIT'}}\"")
    return data


def _scalar(value: Any, kind: str, where: str) -> Any:
    if kind in _FLOATS:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise InputError(f"{where} is a {kind}: give a number, not {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise InputError(f"{where} is a {kind}: give a finite number, not {value!r}")
        return value
    if kind in _INTS:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value != int(value):
            raise InputError(f"{where} is an integer ({kind}): give a whole number, not {value!r}")
        low, high = _INTS[kind]
        if not low <= int(value) <= high:
            raise InputError(f"bad value {value!r} for {where} ({kind}): it must be between "
                             f"{low} and {high}")
        return int(value)
    if kind == "boolean" or kind == "bool":
        if not isinstance(value, bool):
            raise InputError(f"{where} is a boolean: give true or false, not {value!r}")
        return value
    if kind in _STRINGS or _BOUNDED_STRING.match(kind):
        if isinstance(value, (dict, list)) or value is None:
            raise InputError(f"{where} is a string: give text, not {value!r}")
        return value if isinstance(value, str) else str(value)
    return None  # not a primitive


def _convert(value: Any, kind: str, current: Any, where: str) -> Any:
    """``value`` as a value for a field of type ``kind`` (``current`` is its default)."""
    seq = _SEQUENCE.match(kind) or _ARRAY.match(kind)
    if seq:
        element = seq.group(1)
        if not isinstance(value, list):
            raise InputError(f"{where} is a list ({kind}): give [a, b, ...], not {value!r}")
        if _ARRAY.match(kind) and len(value) != int(seq.group(2)):
            raise InputError(f"{where} holds exactly {seq.group(2)} values, not {len(value)}")
        return [_convert(v, element, None, f"{where}[{i}]") for i, v in enumerate(value)]
    converted = _scalar(value, kind, where)
    if converted is not None:
        return converted
    # A nested message, e.g. geometry_msgs/Vector3.
    if not isinstance(value, dict):
        raise InputError(f"{where} is a {kind} message: give a mapping like {{x: 0.2}}, "
                         f"not {value!r}")
    if current is None:
        package, _, name = kind.partition("/")
        current = message_class(f"{package}/msg/{name.split('/')[-1]}")()
    return fill_message(current, value, where=where)


def fill_message(msg: Any, values: dict, *, where: str | None = None) -> Any:
    """Set ``msg``'s fields from ``values`` (a mapping); returns ``msg``."""
    fields = msg.get_fields_and_field_types()
    label = where or type_name(type(msg))
    for key, value in values.items():
        if key not in fields:
            raise InputError(f"unknown field {key!r} in {label}: its fields are "
                             f"{', '.join(fields)}")
        path = f"{where}.{key}" if where else key
        converted = _convert(value, fields[key], getattr(msg, key), path)
        try:
            setattr(msg, key, converted)
        except (AssertionError, TypeError, ValueError) as exc:
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise InputError(f"bad value {value!r} for {path} ({fields[key]}): {reason}") from exc
    return msg


def message_to_data(msg: Any) -> Any:
    """A message as plain dicts/lists/scalars, fields in declaration order."""
    if hasattr(msg, "get_fields_and_field_types"):
        return {key: message_to_data(getattr(msg, key)) for key in msg.get_fields_and_field_types()}
    if isinstance(msg, (list, tuple)) or type(msg).__name__ in ("array", "ndarray"):
        return [message_to_data(v) for v in msg]
    if isinstance(msg, bytes):
        return list(msg)
    return msg


def message_to_yaml(msg: Any) -> str:
    """What ``ros2 topic echo`` prints for one message (without the ``---`` line)."""
    import yaml

    def plain(value):
        if hasattr(value, "item"):  # numpy scalars from array fields
            return value.item()
        if isinstance(value, dict):
            return {k: plain(v) for k, v in value.items()}
        if isinstance(value, list):
            return [plain(v) for v in value]
        return value

    return yaml.safe_dump(plain(message_to_data(msg)), default_flow_style=False,
                          sort_keys=False, width=1000).rstrip("\n")
