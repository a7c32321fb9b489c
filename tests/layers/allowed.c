/* tests/layers/allowed.c -- compiled with the include path of layer LAYER
 * (tests/layers.cmake): every header the layers below export must be
 * reachable, so that the refusals of upward.c are not a broken path. */
#include HEADER
int symdyn_layers_probe;
