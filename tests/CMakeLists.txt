# Cross-component tests. Unit tests live beside their component (core/*/test, plugins/*/*/test).
