// kdswap entry point (the frame loop arrives with host/app.cpp).
int main() { return 0; }
