"""Bag tools (placeholder)."""
