// Placeholder until node/volume_renderer.cpp lands; removed by it.
namespace kdswap::node {}
