"""Reporting: report pages, the report runner and the interactive explorer."""
