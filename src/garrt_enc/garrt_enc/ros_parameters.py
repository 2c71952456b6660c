"""Declaring node parameters with descriptors from one table, and reading them back.

Values are checked before they are set (finite, within range, one of the choices), so a bad
`set_parameters` call is refused with a reason instead of reaching the node's logic.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterUninitializedException,
)
from rclpy.node import Node
from rclpy.parameter import Parameter

INT64 = 2**63


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter: its default (which fixes its type), what it means, and optionally a range (for
    numbers), the values allowed (for strings), a `check(value) -> reason or None` for what a range
    cannot say, and whether it may change after start-up.

    An empty-list default says nothing about the element type: give `array_type` for those.
    """

    name: str
    default: Any
    description: str
    minimum: float | None = None
    maximum: float | None = None
    array_type: Parameter.Type | None = None
    choices: tuple[str, ...] | None = None
    check: Callable[[Any], str | None] | None = None
    read_only: bool = False


def _descriptor(spec: ParameterSpec) -> ParameterDescriptor:
    descriptor = ParameterDescriptor(description=spec.description, read_only=spec.read_only)
    if spec.minimum is not None or spec.maximum is not None:
        if isinstance(spec.default, int) and not isinstance(spec.default, bool):
            descriptor.integer_range = [
                IntegerRange(
                    from_value=-INT64 if spec.minimum is None else int(spec.minimum),
                    to_value=INT64 - 1 if spec.maximum is None else int(spec.maximum),
                    step=1,
                )
            ]
        else:
            descriptor.floating_point_range = [
                FloatingPointRange(
                    from_value=-math.inf if spec.minimum is None else float(spec.minimum),
                    to_value=math.inf if spec.maximum is None else float(spec.maximum),
                )
            ]
    if spec.choices is not None:
        descriptor.additional_constraints = f"one of: {', '.join(spec.choices)}"
    return descriptor


def declare_parameters(node: Node, specs: list[ParameterSpec], strict: bool = True) -> dict[str, str]:
    """Declare every parameter with its descriptor; every later change is checked (`problem`).

    A value given at start-up that rclpy refuses (wrong type, out of range) raises ValueError with the
    reason; with `strict=False` (a managed node, whose configure then fails) that parameter keeps its
    default and the reason is returned instead, by parameter name.
    """
    refused = {}
    for spec in specs:
        descriptor = _descriptor(spec)
        empty_list = isinstance(spec.default, list) and not spec.default
        default = spec.array_type if empty_list else spec.default
        try:
            node.declare_parameter(spec.name, default, descriptor)
        except (InvalidParameterTypeException, InvalidParameterValueException) as error:
            if strict:
                raise ValueError(f"parameter {spec.name}: {error}") from error
            node.declare_parameter(spec.name, default, descriptor, ignore_override=True)
            refused[spec.name] = str(error)
    by_name = {spec.name: spec for spec in specs}
    node.add_on_set_parameters_callback(lambda params: _check(params, by_name))
    return refused


def parameter_values(node: Node, specs: list[ParameterSpec]) -> dict[str, Any]:
    """Current values by name; a list parameter never set reads as its (empty) default."""
    values = {}
    for spec in specs:
        try:
            values[spec.name] = node.get_parameter(spec.name).value
        except ParameterUninitializedException:
            values[spec.name] = spec.default
    return values


def problem(spec: ParameterSpec, value: Any) -> str | None:
    """Why `value` is not allowed for the parameter (not finite, out of range, not a choice), or None."""
    if spec.choices is not None and value not in spec.choices:
        return f"{spec.name} must be one of {', '.join(spec.choices)}; got {value!r}"
    for item in value if isinstance(value, (list, tuple)) else [value]:
        if isinstance(item, bool) or not isinstance(item, (int, float)):
            continue
        if isinstance(item, float) and not math.isfinite(item):
            return f"{spec.name} must be finite, got {item}"
        if (spec.minimum is not None and item < spec.minimum) or (
            spec.maximum is not None and item > spec.maximum
        ):
            return f"{spec.name} must be in [{spec.minimum}, {spec.maximum}], got {item}"
    return None if spec.check is None else spec.check(value)


def parameter_problems(node: Node, specs: list[ParameterSpec]) -> list[str]:
    """What is wrong with the parameters' current values (e.g. those given at start-up)."""
    values = parameter_values(node, specs)
    return [reason for spec in specs if (reason := problem(spec, values[spec.name])) is not None]


def _check(params: list[Parameter], specs: dict[str, ParameterSpec]) -> SetParametersResult:
    for param in params:
        spec = specs.get(param.name)
        reason = None if spec is None else problem(spec, param.value)
        if reason is not None:
            return SetParametersResult(successful=False, reason=reason)
    return SetParametersResult(successful=True)
