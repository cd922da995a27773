"""Loads and gusts: the gust plant, CS-25 discrete gusts and continuous turbulence."""
