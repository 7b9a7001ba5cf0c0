# motion-rig-sim
