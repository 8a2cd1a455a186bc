#include "texbake/registry.h"

namespace texbake {

void registerMappings(Registry& r);
void registerBasicTextures(Registry& r);
void registerCheckerboard(Registry& r);
void registerDots(Registry& r);
void registerNoiseTextures(Registry& r);
void registerStripesRingsWood(Registry& r);
void registerImageTextures(Registry& r);
void registerRemapRamp(Registry& r);
void registerNormalMap(Registry& r);
void registerAntialias(Registry& r);

void registerBuiltinNodes(Registry& r) {
    registerMappings(r);
    registerBasicTextures(r);
    registerCheckerboard(r);
    registerDots(r);
    registerNoiseTextures(r);
    registerStripesRingsWood(r);
    registerImageTextures(r);
    registerRemapRamp(r);
    registerNormalMap(r);
    registerAntialias(r);
}

}  // namespace texbake
