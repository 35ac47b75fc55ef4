// Placeholder until host/app.cpp lands; removed by it.
namespace kdswap::host {}
