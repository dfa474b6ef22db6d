"""The bundled study files (``cocreate study NAME``; see :mod:`cocreate_ma.studies.definition`)."""
