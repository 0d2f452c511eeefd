"""Exceptions of rovi_vision.rgb (LineMod template matching)."""


class LinemodError(RuntimeError):
    """A LineMod component that cannot do its work (e.g. no template could be trained)."""


class LinemodParamError(ValueError):
    """A parameter or an input of a LineMod component that is out of range; the message names it."""


class TemplateCacheError(LinemodError):
    """A template cache folder that is unreadable or inconsistent with its manifest."""
