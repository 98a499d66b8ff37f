"""Default block rates [Hz] of the SIL graph (overridable per scenario, section 'rates').

The plant period is the base tick: every other rate divides it into a whole
number of ticks.  At 50 Hz everywhere a lockstep tick through the four-hop
ROS chain (plant -> sensors -> GNC -> RCS -> plant) takes a small fraction of
the 20 ms period, so a lockstep flight runs many times faster than real time
(docs/performance.md gives the figures), while the RK4 integrator runs two
substeps per tick.
"""

PLANT_HZ = 50.0
SENSORS_HZ = 50.0
GNC_HZ = 50.0
RCS_HZ = 50.0
INTEGRATOR_SUBSTEPS = 2
