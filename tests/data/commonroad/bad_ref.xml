<?xml version="1.0" ?>
<commonRoad benchmarkID="ZAM_Bad-1_1_T-1" commonRoadVersion="2020a" timeStepSize="0.1">
  <lanelet id="1">
    <leftBound>
      <point>
        <x>0</x>
        <y>0</y>
      </point>
      <point>
        <x>25</x>
        <y>0</y>
      </point>
      <point>
        <x>50</x>
        <y>0</y>
      </point>
      <lineMarking>dashed</lineMarking>
    </leftBound>
    <rightBound>
      <point>
        <x>0</x>
        <y>-3.5</y>
      </point>
      <point>
        <x>25</x>
        <y>-3.5</y>
      </point>
      <point>
        <x>50</x>
        <y>-3.5</y>
      </point>
      <lineMarking>solid</lineMarking>
    </rightBound>
    <successor ref="99"/>
    <laneletType>urban</laneletType>
  </lanelet>
</commonRoad>
