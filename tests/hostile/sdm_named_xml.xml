model plain
coord q
frame f : rotz(q)
body b frame f mass 1 com 1, 0, 0
