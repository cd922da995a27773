"""Control surfaces flown through servos: the wing with its flaps as one state space, the servos and
their limits, and the time response of a loop whose flaps saturate (docs/flaps.md)."""
