"""Certificates: the paper's Lyapunov certificate and the computed one, beside the true decay rate."""
