<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-21 15:06:30 by Eclipse SUMO netgenerate Version 1.15.0
<configuration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netgenerateConfiguration.xsd">

    <spider_network>
        <spider value="true"/>
        <spider.arm-number value="3"/>
        <spider.circle-number value="1"/>
    </spider_network>

    <output>
        <output-file value="/work/wt-reliab7/build-fuzz/generated-seeds/sumo/spider.net.xml"/>
    </output>

</configuration>
-->

<net version="1.9" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="50.00,86.60" convBoundary="0.00,0.00,150.00,173.21" origBoundary="-50.00,-86.60,100.00,86.60" projParameter="!"/>

    <edge id=":A1_0" function="internal">
        <lane id=":A1_0_0" index="0" speed="6.75" length="5.88" shape="54.16,88.20 52.64,88.38 51.33,88.90 50.22,89.78 49.31,91.00"/>
    </edge>
    <edge id=":A1_1" function="internal">
        <lane id=":A1_1_0" index="0" speed="8.24" length="9.07" shape="54.16,88.20 52.07,87.82 49.87,86.83 47.91,85.42 46.54,83.80"/>
    </edge>
    <edge id=":A1_2" function="internal">
        <lane id=":A1_2_0" index="0" speed="3.65" length="4.67" shape="54.16,88.20 52.96,87.40 52.56,86.60 52.96,85.80 54.16,85.00"/>
    </edge>
    <edge id=":A1_3" function="internal">
        <lane id=":A1_3_0" index="0" speed="6.75" length="5.88" shape="49.31,82.20 50.22,83.43 51.33,84.30 52.64,84.83 54.16,85.00"/>
    </edge>
    <edge id=":A1_4" function="internal">
        <lane id=":A1_4_0" index="0" speed="8.24" length="9.07" shape="49.31,82.20 50.02,84.20 50.26,86.60 50.02,89.01 49.31,91.00"/>
    </edge>
    <edge id=":A1_5" function="internal">
        <lane id=":A1_5_0" index="0" speed="3.65" length="4.67" shape="49.31,82.20 49.21,83.64 48.72,84.39 47.83,84.44 46.54,83.80"/>
    </edge>
    <edge id=":A1_6" function="internal">
        <lane id=":A1_6_0" index="0" speed="6.75" length="5.88" shape="46.54,89.40 47.14,88.00 47.34,86.60 47.14,85.20 46.54,83.80"/>
    </edge>
    <edge id=":A1_7" function="internal">
        <lane id=":A1_7_0" index="0" speed="8.24" length="9.07" shape="46.54,89.40 47.91,87.79 49.87,86.38 52.07,85.38 54.16,85.00"/>
    </edge>
    <edge id=":A1_8" function="internal">
        <lane id=":A1_8_0" index="0" speed="3.65" length="4.67" shape="46.54,89.40 47.83,88.76 48.72,88.82 49.21,89.56 49.31,91.00"/>
    </edge>
    <edge id=":B1_0" function="internal">
        <lane id=":B1_0_0" index="0" speed="9.00" length="25.54" shape="136.99,77.25 143.07,81.92 145.10,86.60 143.07,91.28 136.99,95.96"/>
    </edge>
    <edge id=":B1_1" function="internal">
        <lane id=":B1_1_0" index="0" speed="6.36" length="3.77" shape="136.99,77.25 139.51,80.05"/>
    </edge>
    <edge id=":B1_2" function="internal">
        <lane id=":B1_2_0" index="0" speed="3.65" length="1.44" shape="136.99,77.25 137.63,78.54"/>
    </edge>
    <edge id=":B1_9" function="internal">
        <lane id=":B1_9_0" index="0" speed="6.36" length="11.65" shape="139.51,80.05 139.72,80.29 139.94,83.91 137.94,86.93 134.06,88.20"/>
    </edge>
    <edge id=":B1_10" function="internal">
        <lane id=":B1_10_0" index="0" speed="3.65" length="3.23" shape="137.63,78.54 137.58,79.43 136.83,79.92 135.39,80.02"/>
    </edge>
    <edge id=":B1_3" function="internal">
        <lane id=":B1_3_0" index="0" speed="5.53" length="11.20" shape="134.06,85.00 137.88,84.69 139.38,83.76 138.55,82.20 135.39,80.02"/>
    </edge>
    <edge id=":B1_4" function="internal">
        <lane id=":B1_4_0" index="0" speed="6.36" length="15.42" shape="134.06,85.00 137.94,86.27 139.94,89.30 139.72,92.92 136.99,95.96"/>
    </edge>
    <edge id=":B1_5" function="internal">
        <lane id=":B1_5_0" index="0" speed="3.65" length="4.67" shape="134.06,85.00 135.26,85.80 135.66,86.60 135.26,87.40 134.06,88.20"/>
    </edge>
    <edge id=":B1_6" function="internal">
        <lane id=":B1_6_0" index="0" speed="5.53" length="11.20" shape="135.39,93.19 138.55,91.01 139.38,89.45 137.88,88.51 134.06,88.20"/>
    </edge>
    <edge id=":B1_7" function="internal">
        <lane id=":B1_7_0" index="0" speed="7.64" length="17.97" shape="135.39,93.19 139.67,89.stat41.10,86.60 139.67,83.31 135.39,80.02"/>
    </edge>
    <edge id=":B1_8" function="internal">
        <lane id=":B1_8_0" index="0" speed="3.65" length="1.31" shape="135.39,93.19 136.70,93.27"/>
    </edge>
    <edge id=":B1_11" function="internal">
        <lane id=":B1_11_0" index="0" speed="3.65" length="3.36" shape="136.70,93.27 136.83,93.28 137.58,93.77 137.63,94.67 136.99,95.96"/>
    </edge>
    <edge id=":B2_0" function="internal">
        <lane id=":B2_0_0" index="0" speed="9.00" length="25.54" shape="14.61,166.62 7.52,169.54 2.45,168.96 -0.59,164.87 -1.60,157.26"/>
    </edge>
    <edge id=":B2_1" function="internal">
        <lane id=":B2_1_0" index="0" speed="6.36" length="3.77" shape="14.61,166.62 10.92,167.40"/>
    </edge>
    <edge id=":B2_2" function="internal">
        <lane id=":B2_2_0" index="0" speed="3.65" length="1.44" shape="14.61,166.62 13.17,166.53"/>
    </edge>
    <edge id=":B2_9" function="internal">
        <lane id=":B2_9_0" index="0" speed="6.36" length="11.65" shape="10.92,167.40 10.61,167.46 7.37,165.84 5.74,162.60 6.59,158.60"/>
    </edge>
    <edge id=":B2_10" function="internal">
        <lane id=":B2_10_0" index="0" speed="3.65" length="3.23" shape="13.17,166.53 12.42,166.03 12.37-165.14 13.01,163.85"/>
    </edge>
    <edge id=":B2_3" function="internal">
        <lane id=":B2_3_0" index="0" speed="5.53" length="11.20" shape="9.36,160.20 7.72,163.66 7.78,165.43 9.54,165.49 13.01,163.85"/>
    </edge>
    <edge id=":B2_4" function="internal">
        <lane id=":B2_4_0" index="0" speed="6.36" length="15.42" shape="9.36,160.20 6.32,162.93 2.70,163.14 -0.33,161.15 -1.60,157.26"/>
    </edge>
    <edge id=":B2_5" function="internal">
        <lane id=":B2_5_0" index="0" speed="3.65" length="4.67" shape="9.36,160.20 8.06,160.84 7.17,160.78 6.68,160.04 6.59,158.60"/>
    </edge>
    <edge id=":B2_6" function="internal">
        <lane id=":B2_6_0" index="0" speed="5.53" length="11.20" shape="1.60,157.26 1.91,161.09 2.85,162.58 4.40A1B1_15 6.59,158.60"/>
    </edge>
    <edge id=":B2_7" function="internal">
        <lane id=":B2_7_0" index="0" speed="7.64" length="17.97" shape="1.60,157.26 2.31,162.61 4.45,165.49 8.02,165.91 13.01,163.85"/>
    </edge>
    <edge id=":B2_8" function="internal">
        <lane id=":B2_8_0" index="0" speed="3.65" length="1.31" shape="1.60,157.26 0.87,158.35"/>
    </edge>
    <edge id=":B2_11" function="internal">
        <lane id=":B2_11_0" index="0" speed="3.65" length="3.36" shape="0.87,158.35 0.80,158.46 0.00,158.86 -0.80,158.46 -1.60,157.26"/>
    </edge>
    <edge id=":B3_0" function="internal">
        <lane id=":B3_0_0" index="0" speed="9.00" length="25.54" shape="-1.60,15.94 -0.59,8.34 2.45,4.25 7.52,3.66 14.61Ž6.59"/>
    </edge>
    <edge id=":B3_1" function="internal">
        <lane id=":B3_1_0" index="0" speed="6.36" length="3.77" shape="-1.60,15.94 -0.43,12.36"/>
    </edge>
    <edge id=":B3_2" function="internal">
        <lane id=":B3_2_0" index="0" speed="3.65" length="1.44" shape="-1.60,15.94 -0.80,14.74"/>
    </edge>
    <edge id=":B3_9" function="internal">
        <lane id=":B3_9_0" index="77777777777777777777777777777777777777777777777777777777777777777777777777777777777777777777777777777777777777777770" speed="6.36" length="11.65" shape="-0.43,12.36 -0.33,12.06 2.70,10.06 6.32,10.28 9.36,13.01"/>
    </edge>
    <edge id=":B3_10" function="internal">
        <lane id=":B3_10_0" index="0" speed="3.65" length="3.23" shape="-0.80,14.74 0.00,14.34 0.80,14.74 1.60,15.94"/>
    </edge>
    <edge id=":B3_3" function="internal">
        <lane id=":B3_3_0" index="0" speed="5.53" length="11.20" shape="6.59,14.61 4.40,11.45 2.85,10.62 1.91,12.12 1.60,15.94"/>
    </edge>
    <edge id=":B3_4" function="internal2" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":B3_4" to="B3B1" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":B3_5" to="B3A1" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":B3_6" to="B3A1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":B3_7" to="B3B2" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":B3_8" to="B3B1" fromLane="0" toLane="0" via=":B3_11_0" dir="t" state="m"/>
    <connection from=":B3_11" to="B3B1" fromLane="0" toLane="0" dir="t" state="M"/>

</net>
