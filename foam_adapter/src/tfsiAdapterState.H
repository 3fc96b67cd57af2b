// State the tfsiCoupling function object shares with the tfsiDirectForcing fvOption (same library).
#ifndef tfsiAdapterState_H
#define tfsiAdapterState_H

namespace tfsi
{
namespace adapter
{
//- coupling.solid_force of the engine: 0 slip, 1 reaction; -1 before the engine's hello.
int& solidForceMode();
} // namespace adapter
} // namespace tfsi

#endif
