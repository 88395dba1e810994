<?xml version="1.0"?>
<LandXML version="1.2" date="2024-01-01" time="00:00:00">
<Units><Metric areaUnit="squareMeter" linearUnit="meter" volumeUnit="cubicMeter" temperatureUnit="celsius" pressureUnit="HPA"/></Units>
<Alignments>
<Alignment name="A" length="100" staStart="0">
<CoordGeom>
<Spiral spiType="clothoid" length="1e9" radiusStart="INF" radiusEnd="200" rot="cw"><Start>0 0</Start><PI>33.3 0</PI><End>48 12</End></Spiral>
</CoordGeom>
</Alignment>
</Alignments>
</LandXML>
