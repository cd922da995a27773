"""Control design: LQR, LQG and H-infinity synthesis, gain scheduling and robust flutter."""
