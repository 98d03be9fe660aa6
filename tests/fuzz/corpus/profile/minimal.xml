<dds><profiles><participant profile_name="saegt_participant"><rtps/></participant></profiles></dds>
