"""aerokit's core, one subpackage per responsibility; docs/architecture.md says what each holds
and which it may import (checked by ``lint-imports``)."""
