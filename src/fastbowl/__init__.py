"""fastbowl: subject-specific simulation of the front foot contact phase of fast bowling.

A re-implementation of the model of Felton (2014, Loughborough PhD thesis) and the pipeline
around it: bowler data, the compiled simulator, subject-specific parameters, performance data,
optimisation and studies.
"""

__version__ = "0.1.0"
