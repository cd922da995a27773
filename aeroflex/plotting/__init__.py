"""Plot functions in python-control's manner: each reads only the attributes of what it draws.

Data modules import them; they import no data module."""
