"""The cyclic robot of DeJong, Colgate & Peshkin (2011), doi:10.1115/1.4004648.

A pedal on a Modified Pantograph (here an A-frame), two slider-crank Crank Arms
and a Differential (DeJong 2011, section 5.1, Fig. 5).
"""
