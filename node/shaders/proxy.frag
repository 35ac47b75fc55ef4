// The view depth of every face of the occupied blocks, blended with min into location 0 (where
// the pixel's ray enters the first block) and with max into location 1 (where it leaves the
// last one).
in float vDepth;
layout(location = 0) out float enter;
layout(location = 1) out float leave;
void main() {
    enter = vDepth;
    leave = vDepth;
}
