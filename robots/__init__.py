"""URDF arms that ship with nfdi (installed as the package data ``nfdi.robots``)."""
