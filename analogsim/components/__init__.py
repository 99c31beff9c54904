"""Every component family of the PACE 231-R, one module per family.

Importing this package registers every type in ``analogsim.component.REGISTRY`` (each module
decorates its classes with ``@register``), which is how ``component_class(type_name)`` finds
them.
"""
from . import amplifiers, dfg, integrator, potentiometer, reference, resolver, servo, sources, switching

__all__ = ["amplifiers", "dfg", "integrator", "potentiometer", "reference", "resolver", "servo",
           "sources", "switching"]
