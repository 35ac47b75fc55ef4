// kdswap entry point.
#include "host/app.h"

int main(int argc, char** argv) { return kdswap::host::run(argc, argv); }
