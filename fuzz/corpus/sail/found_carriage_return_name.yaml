# The paper's 1nt.
name: paper(30             # [-] beagma
hub:
  mass: 2                  # [kg] bus, mast, # The papepayrN4YlA