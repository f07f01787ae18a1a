# tests (being written)
