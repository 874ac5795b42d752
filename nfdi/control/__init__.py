"""Controllers with one interface (:class:`~nfdi.control.base.Controller`)."""

from nfdi.control.base import Controller

__all__ = ["Controller"]
