"""Markdown reports generated from committed run outputs (no number is typed by hand)."""
