# The same key twice in one section: yaml-cpp would silently keep the first.
name: duplicate
membrane:
  divisions: 6
  thickness: 2.5e-6
  divisions: 12
