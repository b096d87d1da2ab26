"""Public helpers for plugin configuration classes (attrs fields with units, validators, Param)."""

from aerokit.core.contract.fields import Param, between, describe_fields, field, ge, gt, one_of, optional, weights3

__all__ = ["Param", "between", "describe_fields", "field", "ge", "gt", "one_of", "optional", "weights3"]
