"""Public helpers for plugin configuration classes (attrs fields with units, validators, Param)."""

from aerokit.core.contract.fields import (Param, between, config_options, describe_fields, field, ge, gt, height_field,
                                          one_of, optional, weights3)

__all__ = ["Param", "between", "config_options", "describe_fields", "field", "ge", "gt", "height_field", "one_of",
           "optional", "weights3"]
