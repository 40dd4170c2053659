"""Typed configuration: pydantic models validated once at the boundary, loaded from YAML.

``load`` reads files and turns every failure into one line naming the file and the field;
``sim``, ``scenario``, ``campaign``, ``features`` and ``train`` hold the models of each kind
of file in ``configs/``. Every default lives in ``configs/``; the models only declare types
and allowed ranges.
"""
