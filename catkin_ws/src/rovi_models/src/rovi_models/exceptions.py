"""Exceptions of rovi_models. All derive from ValueError, so callers may catch either."""


class RoviModelsError(ValueError):
    """Base class of every error raised by rovi_models."""


class UnknownModelError(RoviModelsError):
    """A model name that is not a plain, known model name (the message lists the known models)."""


class ModelFileError(RoviModelsError):
    """A model file (PCD, OBJ, YAML) that is missing or malformed."""


class WorldFormatError(RoviModelsError):
    """A world file that is not the SDF subset rovi_models writes (the message says where)."""
