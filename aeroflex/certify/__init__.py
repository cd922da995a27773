"""Certificates and clearance: the paper's Lyapunov certificate and the computed one beside the true decay
rate, and the flutter clearance of CS-25.629 (`envelope`)."""
