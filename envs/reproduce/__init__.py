"""Reproductions of the numbers of the source papers (``suspension-gym reproduce``)."""
