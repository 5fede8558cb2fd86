// ESM's shadow factor (E1, E3): min(1, exp(−C·z) · stored) for a map holding exp(C·z0);
// for a map holding C·z0 (log space) the same product is exp(stored − C·z).
float esmVisibility(float stored, float z, float c) {
    return min(1.0, exp(-c * z) * stored);
}

float esmVisibilityLog(float storedLog, float z, float c) {
    return min(1.0, exp(storedLog - c * z));
}
