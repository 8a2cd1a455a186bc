#include "texbake/registry.h"

namespace texbake {

void registerMappings(Registry& r);
void registerBasicTextures(Registry& r);
void registerPatternTextures(Registry& r);
void registerNoiseTextures(Registry& r);
void registerProceduralTextures(Registry& r);
void registerImageTextures(Registry& r);
void registerEngineTextures(Registry& r);
void registerNormalMap(Registry& r);
void registerAntialias(Registry& r);

void registerBuiltinNodes(Registry& r) {
    registerMappings(r);
    registerBasicTextures(r);
    registerPatternTextures(r);
    registerNoiseTextures(r);
    registerProceduralTextures(r);
    registerImageTextures(r);
    registerEngineTextures(r);
    registerNormalMap(r);
    registerAntialias(r);
}

}  // namespace texbake
