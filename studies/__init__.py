"""Studies of the aeroflex report: one module per page, each with ``run(page)``.

Run them all with ``aeroflex report``, or one alone with ``python -m studies.<name>``.
"""
