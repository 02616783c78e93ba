"""Output circuits: one module per circuit, registered in :mod:`.registry`.

A circuit only sees the rotation signal Δθ_p(t) of its electrode pair; it needs
nothing from the flag. The coupled system (:mod:`piezoflag.model.system`)
composes the flag with its pairs' circuits, so this layer sits below
:mod:`piezoflag.model` in the import order.
"""
