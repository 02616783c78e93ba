"""The compiled RK4 time loop, in separate functions (docs/model.md §6.2–§6.5):

* :mod:`.stepper`: the classical RK4 step on the compiled right-hand side;
* :mod:`.hermite`: cubic Hermite interpolation and its root, for event location;
* :mod:`.events`: the circuits' events inside a step (guards, triggers through
  the one switching law) and their application;
* :mod:`.cycles`: per-cycle records, saturation, stationarity and decay;
* :mod:`.loop`: the time loop that composes them.
"""
