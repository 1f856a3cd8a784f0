# stub (filled below)
