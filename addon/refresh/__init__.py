"""Keeping trees and bakes current: the update, the numpy bake, the live handler, the look."""
