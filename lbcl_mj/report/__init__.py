"""Renderers only: tables, figures, recordings and the cells they are written in — each a
function of a study's result (``studies/``) that writes files."""
