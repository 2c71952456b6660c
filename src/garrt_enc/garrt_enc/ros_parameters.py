"""Declaring node parameters with descriptors from one table, and reading them back.

Values are checked before they are set (finite, within range), so a bad `set_parameters` call is
refused with a reason instead of reaching the node's logic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.exceptions import ParameterUninitializedException
from rclpy.node import Node
from rclpy.parameter import Parameter


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter: its default (which fixes its type), what it means, and an optional range.

    An empty-list default says nothing about the element type: give `array_type` for those.
    """

    name: str
    default: Any
    description: str
    minimum: float | None = None
    maximum: float | None = None
    array_type: Parameter.Type | None = None


def declare_parameters(node: Node, specs: list[ParameterSpec]) -> None:
    for spec in specs:
        descriptor = ParameterDescriptor(description=spec.description)
        if spec.minimum is not None or spec.maximum is not None:
            descriptor.floating_point_range = [
                FloatingPointRange(
                    from_value=-math.inf if spec.minimum is None else float(spec.minimum),
                    to_value=math.inf if spec.maximum is None else float(spec.maximum),
                )
            ]
        empty_list = isinstance(spec.default, list) and not spec.default
        node.declare_parameter(spec.name, spec.array_type if empty_list else spec.default, descriptor)
    by_name = {spec.name: spec for spec in specs}
    node.add_on_set_parameters_callback(lambda params: _check(params, by_name))


def parameter_values(node: Node, specs: list[ParameterSpec]) -> dict[str, Any]:
    """Current values by name; a list parameter never set reads as its (empty) default."""
    values = {}
    for spec in specs:
        try:
            values[spec.name] = node.get_parameter(spec.name).value
        except ParameterUninitializedException:
            values[spec.name] = spec.default
    return values


def _check(params: list[Parameter], specs: dict[str, ParameterSpec]) -> SetParametersResult:
    for param in params:
        spec = specs.get(param.name)
        values = param.value if isinstance(param.value, (list, tuple)) else [param.value]
        if spec is None:
            continue
        for value in values:
            if not isinstance(value, float):
                continue
            if not math.isfinite(value):
                return SetParametersResult(
                    successful=False, reason=f"{param.name} must be finite, got {value}"
                )
            if (spec.minimum is not None and value < spec.minimum) or (
                spec.maximum is not None and value > spec.maximum
            ):
                return SetParametersResult(
                    successful=False,
                    reason=f"{param.name} must be in [{spec.minimum}, {spec.maximum}], got {value}",
                )
    return SetParametersResult(successful=True)
