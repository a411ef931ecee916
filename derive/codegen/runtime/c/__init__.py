"""C backend of legdyn through cffi: ``from generated.c import <model>``.

Importing a model compiles its C source once (cached by hash; see _build.py), and the fast lane
(_fastcall/fastcall.c, one for all models) that calls it on one state without cffi.
"""
