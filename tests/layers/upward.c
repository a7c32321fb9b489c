/* tests/layers/upward.c -- compiled with the include path of layer LAYER
 * (tests/layers.cmake): including HEADER, a higher layer's or a lower
 * layer's private header, must not compile. */
#include HEADER
int symdyn_layers_probe;
